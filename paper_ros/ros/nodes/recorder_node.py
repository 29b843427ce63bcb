"""Recorder node: records topics, type-agnostically, to an MCAP bag.

Subscribes with ``raw=True`` (CDR bytes in, CDR bytes out), so it records any
message type whose .msg definition is installed. Topics are found by polling
the ROS graph; by default every /paper/* topic is recorded.

Parameters: ``output`` (bag path, required), ``topics`` (explicit list; empty
= every topic under ``prefix``), ``prefix`` ('/paper/'), ``flush_interval``
(s; the open chunk is written out at least this often, which bounds what a
SIGKILL can lose), ``compression`` ('zstd', 'lz4', 'none'), ``chunk_size``
(bytes), ``discovery_period`` (s), ``log_time`` ('receive': when the
message arrived, as rosbag2 does; 'header': the message's header stamp for
types that start with a std_msgs/Header, so a bag recorded in lockstep plays
back at simulated pace).

SIGINT / SIGTERM close the bag cleanly (summary, footer, rosbag2 metadata).
A path that cannot be opened stops the node at start with the reason; a
write that fails later (disk full, the file's directory gone) stops the
recording with one ERROR on /diagnostics and the log, keeps what was
flushed, and leaves the node (and the graph) running; messages that arrive
after it are counted as ``not_recorded``.
"""
from __future__ import annotations

import importlib

from rclpy.qos import QoSProfile, ReliabilityPolicy

from paper_ros.io.bag import BagWriter
from paper_ros.io.msgdef import MessageDefinitionError, header_stamp_ns, starts_with_header
from paper_ros.ros.diagnostics import ERROR, OK, StatusPublisher, counters
from paper_ros.ros.nodes.base import PaperNode, run_node
from paper_ros.ros.qos import profiles_to_yaml
from paper_ros.ros.topics import DEFAULT_RECORD_PREFIX, STATE_QOS


def message_class(type_name: str):
    """'pkg/msg/Name' → the Python message class (ImportError/AttributeError if absent)."""
    pkg, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


class RecorderNode(PaperNode):
    def __init__(self, context=None, **params):
        super().__init__("paper_recorder", context=context, **params)
        output = self.param("output", "", "MCAP file to write")
        self.topic_list = list(self.param("topics", [""], "topics to record (empty: prefix)"))
        self.topic_list = [t for t in self.topic_list if t]
        self.prefix = self.param("prefix", DEFAULT_RECORD_PREFIX, "record every topic under it")
        flush = float(self.param("flush_interval", 0.5, "seconds between chunk flushes"))
        compression = self.param("compression", "zstd", "zstd, lz4 or none")
        chunk_size = int(self.param("chunk_size", 1 << 20, "bytes per chunk"))
        discovery = float(self.param("discovery_period", 0.1, "seconds between graph polls"))
        self.log_time = self.param("log_time", "receive", "'receive' or 'header'")
        if self.log_time not in ("receive", "header"):
            raise ValueError(f"recorder node: log_time must be 'receive' or 'header', got {self.log_time!r}")
        self._stamped: dict[str, bool] = {}
        if not output:
            raise ValueError("recorder node: parameter 'output' (an .mcap path) is required")
        if flush <= 0 or discovery <= 0:
            raise ValueError("recorder node: flush_interval and discovery_period must be > 0")
        try:
            self.bag = BagWriter(output, chunk_size=chunk_size, compression=compression)
        except OSError as exc:
            raise OSError(exc.errno, f"recorder node: cannot write {output!r}: {exc.strerror or exc}") from exc
        self.write_error = ""
        self.not_recorded = 0
        self.counts: dict[str, int] = {}
        self._subs = {}
        self._skipped: set[str] = set()
        self.done = False
        self.create_timer(discovery, self._discover)
        self.create_timer(flush, self._flush)
        self.status = StatusPublisher(self, "paper_ros: recorder", self._status,
                                      float(self.param("diagnostics_period", 1.0, "seconds between reports")))
        self._discover()
        self.get_logger().info(f"recording {self.topic_list or self.prefix + '*'} to {output}")

    def message_count(self, topic: str) -> int:
        return self.counts.get(topic, 0)

    def _status(self):
        values = {"path": str(self.bag.path), "not_recorded": self.not_recorded, **counters("messages", self.counts)}
        if self.write_error:
            return ERROR, f"recording stopped: {self.write_error}", values
        return OK, "recording", values

    def _failed(self, exc: OSError) -> None:
        """A write failed: stop recording (what was flushed stays readable), say so once."""
        self.write_error = f"{type(exc).__name__}: {exc}"
        self.get_logger().error(f"recording to {self.bag.path} stopped: {self.write_error}")
        self.status.now()

    def _flush(self) -> None:
        if self.write_error or self.bag.closed:
            return
        try:
            self.bag.flush()
        except OSError as exc:
            self._failed(exc)

    def _wanted(self, topic: str) -> bool:
        return topic in self.topic_list if self.topic_list else topic.startswith(self.prefix)

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or topic in self._skipped or not self._wanted(topic):
                continue
            self._subscribe(topic, types[0])

    def _subscribe(self, topic: str, type_name: str) -> None:
        pubs = self.get_publishers_info_by_topic(topic)
        if not pubs:
            return
        try:
            cls = message_class(type_name)
            qos = [p.qos_profile for p in pubs]
            self.bag.add_topic(topic, type_name, profiles_to_yaml(qos[:1]), _type_hash(pubs[0]))
        except (ImportError, AttributeError, ValueError, MessageDefinitionError) as exc:
            self.get_logger().error(f"not recording {topic} ({type_name}): {exc}")
            self._skipped.add(topic)
            return
        # Reliable only if every publisher offers it (what rosbag2 does), else best effort.
        reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in qos)
        sub_qos = QoSProfile(depth=max(STATE_QOS.depth, 1000),
                             reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT)
        self.counts[topic] = 0
        self._stamped[topic] = self.log_time == "header" and starts_with_header(type_name)
        self._subs[topic] = self.create_subscription(
            cls, topic, lambda data, info, t=topic: self._on_message(t, data, info), sub_qos, raw=True)
        self.get_logger().info(f"recording {topic} [{type_name}]")

    def _on_message(self, topic: str, data: bytes, info) -> None:
        now = self.get_clock().now().nanoseconds
        stamp = header_stamp_ns(data) if self._stamped[topic] else None
        log_time = now if stamp is None else stamp
        if self.write_error:
            self.not_recorded += 1
            return
        try:
            self.bag.write(topic, data, log_time=log_time, publish_time=int(info.get("source_timestamp") or now))
        except OSError as exc:
            self.not_recorded += 1
            return self._failed(exc)
        self.counts[topic] += 1

    def finish(self) -> None:
        if not self.bag.closed and not self.write_error:
            try:
                self.bag.close()
            except OSError as exc:
                self.get_logger().error(f"closing {self.bag.path} failed: {exc}")
                return
            total = sum(self.counts.values())
            self.get_logger().info(f"wrote {total} messages on {len(self.counts)} topics to {self.bag.path}")


def _type_hash(endpoint) -> str:
    h = getattr(endpoint, "topic_type_hash", None)
    if h is None:
        return ""
    if isinstance(h, dict):
        value = h.get("value")
        version = h.get("version", 1)
        return f"RIHS{version:02d}_" + bytes(value).hex() if value else ""
    text = str(h)
    return text if text.startswith("RIHS") else ""


def main(args=None) -> int:
    return run_node(RecorderNode, args)
