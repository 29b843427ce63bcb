"""MCAP bags in the layout rosbag2's MCAP storage plugin writes and reads.

Writer: profile ``ros2``; per topic a ``ros2msg`` schema with the full
concatenated definition (:mod:`paper_ros.io.msgdef`) and a ``cdr`` channel
whose metadata carries ``offered_qos_profiles`` (YAML) and ``topic_type_hash``;
zstd-compressed chunks; a ``rosbag2`` metadata record on close. Messages are
raw CDR bytes, so the writer never needs the message classes.

Crash safety: :meth:`BagWriter.flush` closes the open chunk and writes it to
the file, so a process killed afterwards leaves every message up to that
flush readable (the file then lacks its summary and footer, which
:class:`BagReader` does not need).

Reader: streams records, checks chunk CRCs, and on a corrupt or truncated
file stops or skips with a :class:`BagError` that names the byte offset,
having yielded everything readable before it.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Iterable, Iterator

import yaml
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer

from paper_ros.io.msgdef import full_definition

ROS_DISTRO = "kilted"


@dataclass
class TopicInfo:
    """A recorded topic: name, 'pkg/msg/Name' type, QoS YAML and type hash."""

    topic: str
    type: str
    offered_qos_profiles: str = ""
    type_hash: str = ""
    message_count: int = 0


@dataclass
class BagMessage:
    topic: str
    type: str
    data: bytes
    log_time: int      # ns, when the recorder received it
    publish_time: int  # ns, the publisher's source timestamp when known
    sequence: int = 0


class BagError(Exception):
    """A bag is corrupt or truncated at ``offset`` (bytes from the file start)."""

    def __init__(self, path: str, offset: int, reason: str):
        self.path, self.offset, self.reason = path, offset, reason
        super().__init__(f"{path}: unreadable at byte offset {offset}: {reason}")


class BagWriter:
    """Writes raw CDR messages to an MCAP file, rosbag2-compatible.

    path: output file (parent directories are created); chunk_size: bytes of
    uncompressed data per chunk before it is written out; compression:
    'zstd', 'lz4' or 'none'.
    """

    def __init__(self, path: str | os.PathLike, chunk_size: int = 1 << 20, compression: str = "zstd"):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: BinaryIO = open(self.path, "wb")
        comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
        if compression not in comp:
            raise ValueError(f"compression must be one of {', '.join(comp)}, got {compression!r}")
        self._compression = compression if compression != "none" else ""
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=comp[compression])
        self._writer.start(profile="ros2", library="paper_ros")
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self.topics: dict[str, TopicInfo] = {}
        self._sequence: dict[str, int] = {}
        self._first_ns: int | None = None
        self._last_ns: int = 0
        self.message_count = 0
        self.closed = False

    def add_topic(self, topic: str, type_name: str, offered_qos_profiles: str = "",
                  type_hash: str = "") -> None:
        """Register a topic (idempotent). Raises MessageDefinitionError for unknown types."""
        if topic in self._channels:
            return
        if type_name not in self._schemas:
            definition = full_definition(type_name)
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding="ros2msg", data=definition.encode())
        meta = {"offered_qos_profiles": offered_qos_profiles}
        if type_hash:
            meta["topic_type_hash"] = type_hash
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding="cdr", schema_id=self._schemas[type_name], metadata=meta)
        self.topics[topic] = TopicInfo(topic, type_name, offered_qos_profiles, type_hash)
        self._sequence[topic] = 0

    def write(self, topic: str, data: bytes, log_time: int, publish_time: int | None = None) -> None:
        """Append one message (raw CDR) to a registered topic; times in ns."""
        if self.closed:
            raise RuntimeError(f"{self.path}: bag already closed")
        cid = self._channels[topic]
        self._writer.add_message(channel_id=cid, log_time=log_time, data=bytes(data),
                                 publish_time=log_time if publish_time is None else publish_time,
                                 sequence=self._sequence[topic])
        self._sequence[topic] += 1
        self.topics[topic].message_count += 1
        self.message_count += 1
        self._first_ns = log_time if self._first_ns is None else min(self._first_ns, log_time)
        self._last_ns = max(self._last_ns, log_time)

    def flush(self, fsync: bool = False) -> None:
        """Write the open chunk to disk; everything written so far survives a kill."""
        if self.closed:
            return
        self._writer.flush()
        if fsync:
            os.fsync(self._file.fileno())

    def close(self) -> None:
        """Write the rosbag2 metadata record, the summary and the footer."""
        if self.closed:
            return
        self._writer.add_metadata("rosbag2", {
            "serialized_metadata": self._rosbag2_metadata(),
            "ROS_DISTRO": ROS_DISTRO,
        })
        self._writer.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self.closed = True

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _rosbag2_metadata(self) -> str:
        start = self._first_ns or 0
        duration = max(self._last_ns - start, 0)
        info = {
            "rosbag2_bagfile_information": {
                "version": 9,
                "storage_identifier": "mcap",
                "duration": {"nanoseconds": duration},
                "starting_time": {"nanoseconds_since_epoch": start},
                "message_count": self.message_count,
                "topics_with_message_count": [
                    {
                        "topic_metadata": {
                            "name": t.topic,
                            "type": t.type,
                            "serialization_format": "cdr",
                            "offered_qos_profiles": t.offered_qos_profiles,
                            "type_description_hash": t.type_hash,
                        },
                        "message_count": t.message_count,
                    }
                    for t in self.topics.values()
                ],
                "compression_format": "",
                "compression_mode": "",
                "relative_file_paths": [self.path.name],
                "files": [{
                    "path": self.path.name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": self.message_count,
                }],
                "custom_data": {},
                "ros_distro": ROS_DISTRO,
            }
        }
        return yaml.safe_dump(info, sort_keys=False)


class BagReader:
    """Reads a bag written by :class:`BagWriter` or rosbag2 (MCAP storage).

    ``messages()`` yields every readable message in file order; afterwards
    ``errors`` lists what could not be read (each a BagError with its offset)
    and ``complete`` tells whether the footer was reached.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"no such bag: {self.path}")
        self.errors: list[BagError] = []
        self.complete = False
        self.metadata: dict[str, dict[str, str]] = {}

    def topics(self) -> dict[str, TopicInfo]:
        """Every topic of the bag with its message count (reads the whole file)."""
        out: dict[str, TopicInfo] = {}
        for m in self._records(out):
            out[m.topic].message_count += 1
        return out

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Messages in file order, optionally only of ``topics``."""
        wanted = set(topics) if topics is not None else None
        for m in self._records({}):
            if wanted is None or m.topic in wanted:
                yield m

    def _records(self, topic_sink: dict[str, TopicInfo]) -> Iterator[BagMessage]:
        self.errors, self.complete = [], False
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        with open(self.path, "rb") as f:
            reader = StreamReader(f, emit_chunks=True, validate_crcs=False, record_size_limit=1 << 31)
            it = iter(reader.records)
            while True:
                # mcap exposes no record offset; its stream counts consumed bytes.
                record_start = reader._stream.count  # noqa: SLF001
                try:
                    record = next(it)
                except StopIteration:
                    break
                except Exception as exc:  # truncated or garbled record framing: stop here
                    self.errors.append(BagError(str(self.path), record_start, _reason(exc)))
                    return
                if isinstance(record, Chunk):
                    try:
                        inner = breakup_chunk(record, validate_crc=True)
                    except Exception as exc:  # corrupt chunk: skip it, keep going
                        self.errors.append(BagError(str(self.path), record_start, f"corrupt chunk: {_reason(exc)}"))
                        continue
                else:
                    inner = [record]
                for r in inner:
                    if isinstance(r, Schema):
                        schemas[r.id] = r
                    elif isinstance(r, Channel):
                        channels[r.id] = r
                        schema = schemas.get(r.schema_id)
                        if r.topic not in topic_sink:
                            topic_sink[r.topic] = TopicInfo(
                                r.topic, schema.name if schema else "",
                                r.metadata.get("offered_qos_profiles", ""),
                                r.metadata.get("topic_type_hash", ""))
                    elif isinstance(r, Message):
                        ch = channels.get(r.channel_id)
                        if ch is None:
                            self.errors.append(BagError(str(self.path), record_start,
                                                        f"message on unknown channel {r.channel_id}"))
                            continue
                        schema = schemas.get(ch.schema_id)
                        yield BagMessage(ch.topic, schema.name if schema else "", r.data,
                                         r.log_time, r.publish_time, r.sequence)
                    elif isinstance(r, Metadata):
                        self.metadata[r.name] = dict(r.metadata)
                    elif isinstance(r, Footer):
                        self.complete = True
                    elif isinstance(r, (Header, DataEnd)):
                        pass
        if not self.complete and not self.errors:
            self.errors.append(BagError(str(self.path), self.path.stat().st_size,
                                        "file ends before the MCAP footer (recording was interrupted)"))


def recover(src: str | os.PathLike, dst: str | os.PathLike) -> tuple[int, list[BagError]]:
    """Rewrite the readable part of ``src`` as a complete bag ``dst``.

    For files of interrupted recordings (no summary or footer) or with corrupt
    chunks. Returns the number of messages kept and the problems found in src.
    """
    reader = BagReader(src)
    topics = reader.topics()
    n = 0
    with BagWriter(dst) as w:
        for t in topics.values():
            if t.type:
                w.add_topic(t.topic, t.type, t.offered_qos_profiles, t.type_hash)
        for m in reader.messages():
            if m.topic in w.topics:
                w.write(m.topic, m.data, m.log_time, m.publish_time)
                n += 1
    return n, reader.errors


def _reason(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return f"{type(exc).__name__}: {text}" if text != type(exc).__name__ else text
