"""A little-endian CDR (XCDR1, what Fast DDS puts on the wire) writer for messages
whose bulk is arrays: the bytes ``rclpy.serialization.serialize_message`` would
make, built from numpy blocks with no Python object per element, and published
as they are (``Publisher.publish`` takes serialized bytes).

Alignment is counted from the end of the 4-byte encapsulation header; a
primitive aligns to its size; a sequence is a uint32 count, then its
elements (aligned to their first member only when there is one); a string is
a uint32 length that counts its NUL, its bytes, and the NUL.
"""
from __future__ import annotations

import struct

import numpy as np

ENCAPSULATION_CDR_LE = b"\x00\x01\x00\x00"


class CdrWriter:
    def __init__(self) -> None:
        self.buf = bytearray(ENCAPSULATION_CDR_LE)

    def align(self, n: int) -> None:
        self.buf += b"\x00" * ((-(len(self.buf) - 4)) % n)

    def u32(self, v: int) -> None:
        self.align(4)
        self.buf += struct.pack("<I", v)

    def i32(self, v: int) -> None:
        self.align(4)
        self.buf += struct.pack("<i", v)

    def boolean(self, v: bool) -> None:
        self.buf.append(1 if v else 0)

    def f64(self, *v: float) -> None:
        self.align(8)
        self.buf += struct.pack(f"<{len(v)}d", *v)

    def f32(self, *v: float) -> None:
        self.align(4)
        self.buf += struct.pack(f"<{len(v)}f", *v)

    def string(self, s: str) -> None:
        b = s.encode()
        self.u32(len(b) + 1)
        self.buf += b + b"\x00"

    def f64_rows(self, a: np.ndarray) -> None:
        """A sequence of structs of float64 only (geometry_msgs/Point[] …): count, then the rows."""
        a = np.ascontiguousarray(a, "<f8")
        self.u32(len(a))
        if len(a):
            self.align(8)
            self.buf += a.tobytes()

    def header(self, sec: int, nanosec: int, frame_id: str) -> None:
        """std_msgs/Header."""
        self.i32(sec)
        self.u32(nanosec)
        self.string(frame_id)

    def bytes(self) -> bytes:
        return bytes(self.buf)
