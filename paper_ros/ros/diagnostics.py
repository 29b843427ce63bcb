"""Node health on /diagnostics (diagnostic_msgs/DiagnosticArray), the
ROS convention: one DiagnosticStatus per node, at ``period`` seconds and at
once when something goes wrong (a rejected step, a failed write), so a fault
is seen when it happens and not a second later.

Levels: OK; WARN when inputs were rejected or work dropped since the last
report; ERROR when the node could not do its job this period (a step rolled
back, a recording stopped). Values are the node's counters as strings.
"""
from __future__ import annotations

from typing import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from paper_ros.ros.topics import DIAGNOSTICS, STATE_QOS

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR

Report = tuple[bytes, str, dict]   # (level, message, values)


class StatusPublisher:
    """Publishes ``report()`` of its node every ``period`` seconds and on ``now()``."""

    def __init__(self, node, name: str, report: Callable[[], Report], period: float = 1.0):
        self.node, self.name, self.report = node, name, report
        self.pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, STATE_QOS)
        self.published = 0
        node.create_timer(period, self.now)

    def now(self) -> None:
        level, message, values = self.report()
        status = DiagnosticStatus(level=level, name=self.name, message=message, hardware_id=self.node.get_name(),
                                  values=[KeyValue(key=str(k), value=str(v)) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.pub.publish(msg)
        self.published += 1


def counters(prefix: str, counts: dict) -> dict:
    """{prefix/cause: n} for a dict of counts, in a stable order."""
    return {f"{prefix}/{k}": v for k, v in sorted(counts.items())}
