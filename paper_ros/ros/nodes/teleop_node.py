"""Teleop node: drive the handles from the keyboard (like teleop_twist_keyboard).

Reads single keys from the terminal in cbreak mode (restored on exit, also
on Ctrl-C and errors), applies them to a :class:`TeleopState`, and publishes
/paper/handles on every change and at ``rate`` Hz in between, so a
simulation that starts later still gets the current poses.

Parameters: ``scenario`` (initial handles: the scenario's state at t = 0;
default config/scenarios/two_corner_lift.yaml), ``rate`` (Hz), ``step`` (m),
``turn`` (rad), ``frame_id``.
"""
from __future__ import annotations

import os
import select
import sys
import termios
import tty

from paper_msgs.msg import Handles

from paper_ros.io.scenario import load_scenario
from paper_ros.ros.conversions import handles_to_msg
from paper_ros.ros.nodes.base import PaperNode
from paper_ros.ros.topics import HANDLES, STATE_QOS
from paper_ros.run.teleop_keys import KEYMAP, TeleopState
from paper_ros.run.timeline import Timeline
from paper_ros.runtime.paths import scenario_path


class TeleopNode(PaperNode):
    def __init__(self, context=None, **params):
        super().__init__("paper_teleop", context=context, **params)
        path = self.param("scenario", str(scenario_path("two_corner_lift")), "initial handles")
        rate = float(self.param("rate", 30.0, "publish rate in Hz"))
        step = float(self.param("step", 0.005, "metres per move key"))
        turn = float(self.param("turn", 0.1, "radians per rotate key"))
        self.frame_id = self.param("frame_id", "world", "frame of the target poses")
        if rate <= 0 or step <= 0 or turn <= 0:
            raise ValueError("teleop node: rate, step and turn must be > 0")
        scenario = load_scenario(path)
        self.state = TeleopState(Timeline(scenario).at(0.0) or Timeline(scenario).at(scenario.duration),
                                 step, turn)
        self.publisher = self.create_publisher(Handles, HANDLES, STATE_QOS)
        self.sequence = 0
        self.create_timer(1.0 / rate, self.publish)

    @property
    def done(self) -> bool:
        return self.state.quit

    def key(self, k: str) -> str | None:
        status = self.state.apply(k)
        if status is not None and not self.state.quit:
            self.publish()
        return status

    def publish(self) -> None:
        stamp = self.get_clock().now().to_msg()
        self.publisher.publish(handles_to_msg(self.state.handles, stamp, self.sequence, self.frame_id))
        self.sequence += 1


def _read_key(fd: int, timeout: float) -> str | None:
    ready, _, _ = select.select([fd], [], [], timeout)
    if not ready:
        return None
    data = os.read(fd, 1)
    return data.decode(errors="replace") if data else "\x04"


def main(args=None) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=sys.argv if args is None else args)
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd) if os.isatty(fd) else None
    node = None
    try:
        node = TeleopNode()
        if saved is not None:
            tty.setcbreak(fd)
        print(KEYMAP, flush=True)
        print(f"selected {node.state.current.id}", flush=True)
        while rclpy.ok() and not node.done:
            k = _read_key(fd, 0.02)
            if k is not None:
                status = node.key(k)
                if status:
                    print(status, flush=True)
            rclpy.spin_once(node, timeout_sec=0.0)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if saved is not None:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
