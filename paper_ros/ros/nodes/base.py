"""What every paper_ros node shares: parameters from keyword arguments, and main()."""
from __future__ import annotations

import sys
from typing import Any, Callable

from paper_ros.ros.env import ensure_ros_environment

ensure_ros_environment()

import rclpy  # noqa: E402
from rclpy._rclpy_pybind11 import RCLError  # noqa: E402
from rclpy.executors import ExternalShutdownException  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402


class PaperNode(Node):
    """A Node whose keyword arguments override its declared ROS parameters.

    ``ScriptNode(scenario="x.yaml", lockstep=True)`` is the same as running the
    node with ``--ros-args -p scenario:=x.yaml -p lockstep:=true``; the harness
    and the CLI build nodes this way. ``context`` selects the rclpy context.
    """

    def __init__(self, name: str, context=None, **params: Any):
        overrides = [Parameter(k, value=v) for k, v in params.items() if v is not None and v != []]
        super().__init__(name, context=context, parameter_overrides=overrides)
        self._given = set(params)

    def param(self, name: str, default: Any, description: str = "") -> Any:
        """Declare a parameter with its default and return its value."""
        from rcl_interfaces.msg import ParameterDescriptor

        self.declare_parameter(name, default, ParameterDescriptor(description=description))
        return self.get_parameter(name).value

    def finish(self) -> None:
        """Release files and resources; called before the node is destroyed."""

    def log_rejection(self, cause: str, text: str, period: float = 1.0) -> bool:
        """Log a rejection at most once per ``period`` s *per cause* (a flood of
        one kind never hides the first of another); the next line of a cause
        says how many were not logged since. Returns True when it logged."""
        import time
        state = self.__dict__.setdefault("_rejection_log", {})
        now = time.monotonic()
        last, hidden = state.get(cause, (None, 0))
        if last is not None and now - last < period:
            state[cause] = (last, hidden + 1)
            return False
        state[cause] = (now, 0)
        more = f" ({hidden} more like it not logged)" if hidden else ""
        self.get_logger().warning(text + more)
        return True


def run_node(factory: Callable[[], PaperNode], args: list[str] | None = None) -> int:
    """Spin one node until Ctrl-C, SIGTERM or its own ``done``; finish it cleanly.

    The shape of ros2/examples' minimal publisher main(): init, spin, and
    KeyboardInterrupt / ExternalShutdownException end it quietly.
    """
    rclpy.init(args=sys.argv if args is None else args)
    node = None
    try:
        node = factory()
        while rclpy.ok() and not getattr(node, "done", False):
            try:
                rclpy.spin_once(node, timeout_sec=0.1)
            except RCLError:
                if rclpy.ok():
                    raise
                break       # SIGINT/SIGTERM shut the context down between ok() and the wait: a clean stop
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.finish()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
