"""Replay node: plays an MCAP bag back onto its topics, type-agnostically.

Publishes the recorded CDR bytes unchanged, each topic with the QoS it was
recorded with. A corrupt or truncated bag is played up to where it stops being
readable; the error, with its byte offset, is logged and kept in ``errors``.

Parameters: ``bag`` (path, required), ``topics`` (subset to play; empty =
all), ``rate`` (pace factor: 1.0 recorded pace, 2.0 twice as fast; 0 = as
fast as possible), ``lockstep`` (publish one message per ``step()``, for the
harness), ``loop``, ``wait_for_subscribers`` (hold the first message until
every played topic has that many subscribers).
"""
from __future__ import annotations

import time
from typing import Iterator

from paper_ros.io.bag import BagMessage, BagReader
from paper_ros.ros.nodes.base import PaperNode, run_node
from paper_ros.ros.nodes.recorder_node import message_class
from paper_ros.ros.qos import profile_from_yaml


class ReplayNode(PaperNode):
    def __init__(self, context=None, **params):
        super().__init__("paper_replay", context=context, **params)
        path = self.param("bag", "", "MCAP bag to play")
        topics = [t for t in self.param("topics", [""], "topics to play (empty: all)") if t]
        self.pace = float(self.param("rate", 1.0, "pace factor (0: as fast as possible)"))
        self.lockstep = self.param("lockstep", False, "publish one message per step() call")
        self.loop = self.param("loop", False, "start over at the end")
        self.wait_for_subscribers = self.param("wait_for_subscribers", 0, "subscribers to wait for")
        if not path:
            raise ValueError("replay node: parameter 'bag' (an .mcap path) is required")
        if self.pace < 0:
            raise ValueError(f"replay node: rate must be >= 0, got {self.pace}")
        self.reader = BagReader(path)
        info = self.reader.topics()
        self._log_errors()
        missing = [t for t in topics if t not in info]
        if missing:
            self.get_logger().warning(f"{path} has no topic {', '.join(missing)}")
        self.selected = [t for t in info if not topics or t in topics]
        self.publishers_by_topic = {}
        for topic in self.selected:
            try:
                cls = message_class(info[topic].type)
            except (ImportError, AttributeError, ValueError) as exc:
                self.get_logger().error(f"cannot play {topic} ({info[topic].type}): {exc}")
                continue
            qos = profile_from_yaml(info[topic].offered_qos_profiles)
            self.publishers_by_topic[topic] = self.create_publisher(cls, topic, qos)
        self.counts = {t: 0 for t in self.publishers_by_topic}
        self.total = sum(info[t].message_count for t in self.publishers_by_topic)
        self.done = False
        self._iter: Iterator[BagMessage] | None = None
        self._pending: BagMessage | None = None
        self._t0_bag = 0
        self._t0_wall = 0.0
        self.get_logger().info(f"playing {path}: {self.total} messages on {len(self.counts)} topics"
                               + (" (lockstep)" if self.lockstep else f" at x{self.pace:g}"))
        if not self.lockstep:
            self.create_timer(0.001, self._tick)

    @property
    def errors(self):
        return self.reader.errors

    def published_count(self, topic: str) -> int:
        return self.counts.get(topic, 0)

    def matched(self) -> bool:
        return all(p.get_subscription_count() >= self.wait_for_subscribers
                   for p in self.publishers_by_topic.values())

    def _next(self) -> BagMessage | None:
        if self._pending is not None:
            m, self._pending = self._pending, None
            return m
        while True:
            if self._iter is None:
                self._iter = self.reader.messages(self.publishers_by_topic)
            m = next(self._iter, None)
            if m is not None:
                return m
            self._log_errors()
            if not self.loop or not any(self.counts.values()):
                return None
            self._iter = None
            self._t0_wall = 0.0

    def _publish(self, m: BagMessage) -> None:
        self.publishers_by_topic[m.topic].publish(m.data)
        self.counts[m.topic] += 1

    def step(self) -> bool:
        """Publish the next message; False at the end of the bag."""
        m = self._next()
        if m is None:
            self.done = True
            return False
        self._publish(m)
        return True

    def _tick(self) -> None:
        if self.done or not self.matched():
            return
        now = time.monotonic()
        while True:
            m = self._next()
            if m is None:
                self.done = True
                self.get_logger().info(f"replay finished: {sum(self.counts.values())} messages")
                return
            if self._t0_wall == 0.0:
                self._t0_wall, self._t0_bag = now, m.log_time
            due = self._t0_wall + ((m.log_time - self._t0_bag) / 1e9 / self.pace if self.pace > 0 else 0.0)
            if due > now:
                self._pending = m
                return
            self._publish(m)

    def _log_errors(self) -> None:
        for e in self.reader.errors:
            self.get_logger().error(str(e))


def main(args=None) -> int:
    return run_node(ReplayNode, args)
